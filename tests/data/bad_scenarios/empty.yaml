# case: an empty file (only this comment)
