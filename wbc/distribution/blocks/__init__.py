"""The constraint families of the force QP, one block each (see :mod:`.base`)."""
