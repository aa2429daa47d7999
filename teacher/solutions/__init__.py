"""Reference solutions of the course assignments (the teacher's, not in the wheel)."""
