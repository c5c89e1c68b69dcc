# A decision table of 32 binary columns: 4,294,967,296 combinations, refused with its size
# instead of filling the memory.
from des_robot import NO_COMMAND, DecisionTable

table = DecisionTable("huge", inputs={f"bit{i}": ("0", "1") for i in range(32)},
                      rows=[({}, NO_COMMAND)])
