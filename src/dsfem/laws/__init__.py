"""Layer 3: the boundary laws. Bit-rock interaction (friction laws) and top-drive control,
each as parameters packed for the compiled core plus its Python reference. Imports ``model``."""
