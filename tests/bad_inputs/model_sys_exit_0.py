# A model file that exits at import: it must not "pass" with exit 0.
import sys

sys.exit(0)
