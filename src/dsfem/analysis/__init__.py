"""Layer 5: what users ask for. Modes and Campbell diagrams, linear stability, transients,
stick-slip and its metrics, statics in the borehole, severity maps and recommendations, mesh
convergence and the paper's case. Every analysis returns a result object (see ``dsfem.io.results``)."""
