# A model file whose import raises ZeroDivisionError (not one of the loader's usual six).
SCALE = 1 / 0
