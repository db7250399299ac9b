objects: [mug]
sigmas: 0.5
