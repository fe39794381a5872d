foo: 1
bar: [1, 2]
