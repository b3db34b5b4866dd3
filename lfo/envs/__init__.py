"""envs layer; see ../shared/docs/architecture.md."""
