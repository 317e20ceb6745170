# every parameter held: nothing to identify
parameters: []
