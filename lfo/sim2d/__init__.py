"""sim2d layer; see ../shared/docs/architecture.md."""
