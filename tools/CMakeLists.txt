# tools: developer programs (random checkpoints, ...) land here with their issues.
