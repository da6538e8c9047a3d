"""gtdomain: the compiled domain, shared by the compiler gtc and the GraphThink runtime.

`gtdomain.ir` is the domain IR (pydantic, JSON, versioned; no parser import). `gtdomain.prompts`,
`gtdomain.decoding` and `gtdomain.rewards` produce the prompts, the decoding grammars and the reward spec from
a loaded `Domain`, however it was loaded (a .gt file compiled by gtc, a build directory, an IR JSON file):
gtc writes them into its build directory, the runtime calls them directly. Neither gtc nor graphthink is
imported here.
"""
