# A model file that exits with a message at import.
import sys

sys.exit("giving up")
