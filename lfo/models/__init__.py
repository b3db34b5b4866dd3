"""models layer; see ../shared/docs/architecture.md."""
