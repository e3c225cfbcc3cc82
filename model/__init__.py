"""it2rrr: model package."""
