# A model file interrupted (Ctrl-C) while being imported: exit 130, one line.
raise KeyboardInterrupt
