# Bad input: the file is a single string, not a mapping
just some words
