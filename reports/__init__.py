"""it2rrr: reports package."""
