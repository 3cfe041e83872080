name: bad
base: [1]
grid: {nokey: [1]}
parts: []
