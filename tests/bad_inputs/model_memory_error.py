# A model file whose import raises MemoryError.
raise MemoryError("no room for the model")
