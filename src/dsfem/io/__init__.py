"""Layer 1 (bottom): files and figures. Result formats (CSV, JSON, progress), plots, the sweep
engine and the HTML report. Knows arrays and folders, never a model: it imports no other dsfem
layer, so every analysis result can write and plot itself through it."""
