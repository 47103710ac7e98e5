# No control: a = 0.
name: none
label: none
