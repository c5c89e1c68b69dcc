# A model file that recurses without end at import.
def deeper(n):
    return deeper(n + 1)


deeper(0)
