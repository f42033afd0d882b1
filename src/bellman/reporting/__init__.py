"""From computed results to the report: fragments, results.json, provenance, LaTeX."""
