name: no_wake
