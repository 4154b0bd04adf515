"""File formats at the edge: scenario YAML, atomic output writers, the sweep's Parquet
store."""
