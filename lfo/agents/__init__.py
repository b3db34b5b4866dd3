"""agents layer; see ../shared/docs/architecture.md."""
