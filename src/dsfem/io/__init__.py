"""Ground layer: files and figures. Result formats (CSV, JSON, progress), plots and the HTML
report assembled from what each result declares about itself. Knows arrays and folders, never a
model: it imports no dsfem layer but ``dsfem.errors``, so every analysis result can write and
plot itself through it. (The sweep engine is ``dsfem.distributed``.)"""
