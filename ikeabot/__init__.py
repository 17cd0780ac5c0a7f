"""ikeabot: geometric preplanning, dispatch and simulation of furniture assembly."""
