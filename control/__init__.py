"""Driver interfaces, the approach planner, workspace checks, the sequencer and navigation."""
