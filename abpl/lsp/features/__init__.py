"""The language features, one module each, as functions of a `Document` snapshot."""
