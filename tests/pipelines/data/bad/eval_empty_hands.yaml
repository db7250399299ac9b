objects: [mug]
hands: []
