"""Small helpers shared by every layer: errors, atomic writes, command wrappers, seeding."""
