# A model file whose import raises RuntimeError.
raise RuntimeError("the model refuses to load")
