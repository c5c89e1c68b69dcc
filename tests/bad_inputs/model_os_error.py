# A model file that opens a file that is not there while being imported.
with open("/nonexistent-des-robot-folder/table.csv") as fh:
    ROWS = fh.read()
