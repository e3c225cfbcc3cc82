"""it2rrr: sso package."""
