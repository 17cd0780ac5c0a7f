"""abpl: the compiler of ABPL, the object-oriented planning language of IkeaBot."""

__version__ = "0.1.0"
