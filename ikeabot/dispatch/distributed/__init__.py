"""Distributed mode: every robot its own dispatcher, agreeing through messages (paper Section VI).

Modules: protocol (one robot's node: the total order of claims, confirms,
done/failed and stopped messages over a ledger replica), memory (an in-memory
bus that delays and reorders messages, in simulated time, for tests), zenoh_bus
(the Zenoh transport, peer mode on loopback), node_main (a robot process),
launch (`ikeabot dispatch --distributed`: one process per robot).
"""
