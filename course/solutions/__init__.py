"""Reference solutions: delete this folder before handing the kit to students."""
