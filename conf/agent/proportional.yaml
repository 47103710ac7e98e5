# a = -gain * (lift observation).
name: proportional
gain: 0.5
label: proportional-${.gain}
