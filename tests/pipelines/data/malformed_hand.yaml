name: broken
description: [this is: not valid
