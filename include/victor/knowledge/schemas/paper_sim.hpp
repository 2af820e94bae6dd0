// The built-in `paper-sim` schema: the paper's simulated world (Appendix D, Table 7 and the
// appendix prompt), as data in victor's schema JSON format (see knowledge/schema_json.hpp).
#pragma once

namespace victor::schemas {

// Motion strings are the prompt's (canonical); Table 7's variants are aliases.
inline constexpr const char* paper_sim_json = R"json({
  "name": "paper-sim",
  "objects": [
    {"name": "drawer", "default": "The drawer is closed",
     "states": ["The drawer is closed", "The drawer is open"],
     "motions": ["reach the open drawer holder top", "push the drawer forward",
                 "reach the closed drawer holder top", "pull the drawer out"]},
    {"name": "box", "note": "slide forward to open, slide backward to close", "default": "The box is closed",
     "states": ["The box is closed", "The box is open"],
     "motions": ["reach the box holder back", "slide the box holder forward",
                 "reach the box holder front", "slide the box holder backward"]},
    {"name": "light", "default": "The light is closed",
     "states": ["The light is closed", "The light is open"],
     "motions": ["reach and push down the button"]},
    {"name": "blue_block", "default": "The blue block is on the table",
     "states": ["The blue block is in the drawer", "The blue block is on the table", "The blue block is in the box"],
     "motions": ["reach the blue block", "lift the grasped blue block",
                 "move the blue block to the top of the drawer", "move the blue block to the top of the table",
                 "place the blue block down to the drawer", "place the blue block down to the table"]}
  ],
  "motion_aliases": {
    "reach the closed drawer handle top": "reach the closed drawer holder top",
    "reach the opened drawer handle top": "reach the open drawer holder top",
    "reach the open drawer handle top": "reach the open drawer holder top"
  },
  "stages": [
    {"name": "reach the blue block", "object": "blue_block",
     "preconditions": [{"blue_block": "The blue block is on the table"},
                       {"blue_block": "The blue block is in the drawer", "drawer": "The drawer is open"},
                       {"blue_block": "The blue block is in the box", "box": "The box is open"}],
     "effects": {},
     "motions": ["reach the blue block"]},
    {"name": "pick the blue block", "object": "blue_block",
     "preconditions": [{"blue_block": "The blue block is on the table"},
                       {"blue_block": "The blue block is in the drawer", "drawer": "The drawer is open"},
                       {"blue_block": "The blue block is in the box", "box": "The box is open"}],
     "effects": {},
     "motions": ["reach the blue block", "lift the grasped blue block"]},
    {"name": "move the blue block to the drawer", "object": "blue_block",
     "preconditions": [{"blue_block": "The blue block is on the table", "drawer": "The drawer is open"},
                       {"blue_block": "The blue block is in the box", "box": "The box is open", "drawer": "The drawer is open"}],
     "effects": {"blue_block": "The blue block is in the drawer"},
     "motions": ["reach the blue block", "lift the grasped blue block",
                 "move the blue block to the top of the drawer", "place the blue block down to the drawer"]},
    {"name": "move the blue block to the table", "object": "blue_block",
     "preconditions": [{"blue_block": "The blue block is in the drawer", "drawer": "The drawer is open"},
                       {"blue_block": "The blue block is in the box", "box": "The box is open"}],
     "effects": {"blue_block": "The blue block is on the table"},
     "motions": ["reach the blue block", "lift the grasped blue block",
                 "move the blue block to the top of the table", "place the blue block down to the table"]},
    {"name": "open the drawer", "object": "drawer",
     "preconditions": [{"drawer": "The drawer is closed"}], "effects": {"drawer": "The drawer is open"},
     "motions": ["reach the closed drawer holder top", "pull the drawer out"]},
    {"name": "close the drawer", "object": "drawer",
     "preconditions": [{"drawer": "The drawer is open"}], "effects": {"drawer": "The drawer is closed"},
     "motions": ["reach the open drawer holder top", "push the drawer forward"]},
    {"name": "open the box", "object": "box",
     "preconditions": [{"box": "The box is closed"}], "effects": {"box": "The box is open"},
     "motions": ["reach the box holder back", "slide the box holder forward"]},
    {"name": "close the box", "object": "box",
     "preconditions": [{"box": "The box is open"}], "effects": {"box": "The box is closed"},
     "motions": ["reach the box holder front", "slide the box holder backward"]},
    {"name": "open the light", "object": "light",
     "preconditions": [{"light": "The light is closed"}], "effects": {"light": "The light is open"},
     "motions": ["reach and push down the button"]},
    {"name": "close the light", "object": "light",
     "preconditions": [{"light": "The light is open"}], "effects": {"light": "The light is closed"},
     "motions": ["reach and push down the button"]}
  ],
  "synonyms": {
    "turn on": "open", "switch on": "open", "power on": "open", "light up": "open",
    "turn off": "close", "switch off": "close", "power off": "close",
    "pull out": "open", "slide out": "open", "push in": "close", "shut": "close",
    "lamp": "light", "blue block": "blue block", "blue cube": "blue block", "cube": "blue block",
    "block": "blue block", "grab": "pick", "pick up": "pick",
    "grasp": "pick", "lift": "pick", "touch": "reach", "go to": "reach", "approach": "reach",
    "put": "move", "place": "move", "bring": "move", "into": "to", "in": "to", "inside": "to", "onto": "to",
    "on": "to", "lid": "box"
  },
  "examples": [
    {"instruction": "open the drawer then open the box then move the blue block to the table",
     "initial": {"drawer": "The drawer is closed", "box": "The box is closed", "light": "The light is closed",
                 "blue_block": "The blue block is in the drawer"}},
    {"instruction": "move the blue block to the table",
     "initial": {"drawer": "The drawer is open", "box": "The box is open", "light": "The light is open",
                 "blue_block": "The blue block is in the drawer"}}
  ]
})json";

}  // namespace victor::schemas
