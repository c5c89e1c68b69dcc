# A model file whose import fails an assertion: that is bad input (2), not a failed check (1).
assert 1 == 2, "one is not two"
