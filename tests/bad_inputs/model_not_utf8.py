# A model file that is not UTF-8 text (Latin-1 bytes in a string).
NAME = "café"
