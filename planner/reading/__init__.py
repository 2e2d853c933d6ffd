"""Reading PDDL: the benchmark dialects normalised in memory, one-line errors naming the file."""
