name: "abc
duration: 5
