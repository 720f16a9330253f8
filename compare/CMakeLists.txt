# compare: targets are added here as the folder gets code.
