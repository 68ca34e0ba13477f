"""Model definitions. Each module exposes ``MODEL`` (a :class:`codegen.models.spec.ModelSpec`)."""

from . import ngamsom, zhang

#: every model that ``make generate`` emits, in emission order
MODELS = (zhang.MODEL, ngamsom.MODEL)
