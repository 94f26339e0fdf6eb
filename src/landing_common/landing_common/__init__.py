"""What every node of the graph runs the same way. Kept empty: signals.py must import in no time."""
