# case: a bare string as the whole document
just some words
