name: selftest
kind: selftest
scenario: {world: cafe, tray: null}
trials: 8
seed: 7
params: {fail_above: 0.7}
