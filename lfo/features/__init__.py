"""features layer; see ../shared/docs/architecture.md."""
