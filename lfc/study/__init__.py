"""The study layer: everything that knows about the thesis (parameter files, published
tables, cases, claims and artefacts) on top of the thesis-agnostic library."""
