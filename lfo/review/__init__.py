"""review layer; see ../shared/docs/architecture.md."""
