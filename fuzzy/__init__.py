"""it2rrr: fuzzy package."""
