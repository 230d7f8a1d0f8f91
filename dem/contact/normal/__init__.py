"""normal-slot contact laws, one file per law (see docs/contact-laws.md)."""
