# CLI end-to-end tests (added below)
