# pvpython tests
