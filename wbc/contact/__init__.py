"""The supporting contact set: which points carry the distribution, and their Jacobians."""

from wbc.contact.contact_set import ContactSet, build_contact_set

__all__ = ["ContactSet", "build_contact_set"]
