"""Assignment 4 template (a package only so that type checkers tell it from the solution)."""
