"""Student templates, one folder per assignment (handout: README.md; file: submission.py)."""
