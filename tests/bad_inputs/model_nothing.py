# A model file that declares nothing to check.
X = 1
