name: full_wake
