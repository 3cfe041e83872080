description: [a]
