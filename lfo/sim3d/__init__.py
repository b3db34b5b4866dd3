"""sim3d layer; see ../shared/docs/architecture.md."""
