name: "a\_b"
duration: 2
