name: {a: 1}
