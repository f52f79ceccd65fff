"""Host package: contract, FMU build support, co-simulation runner and design tools."""
