# A model that never finishes being imported (the load watch stops it).
X = 0
while True:
    X += 1
