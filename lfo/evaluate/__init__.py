"""evaluate layer; see ../shared/docs/architecture.md."""
