"""Parameter sweeps: the grid, the engine, the SQLite store and the exports."""
