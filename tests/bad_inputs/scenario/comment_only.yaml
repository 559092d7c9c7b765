# Bad input: only a comment: no document
# nothing here
