# case: a list at the top instead of a mapping
- version: 1
- name: x
