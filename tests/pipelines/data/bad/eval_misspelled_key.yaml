objects: [mug]
seed: 3
