"""The registry of optimizers and controllers (built-ins, entry points, ``module:attribute``)
and the checked call of an optimizer through its protocol."""
