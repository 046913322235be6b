"""The layout of the DEM state shared by LogSystem's parts: history slots, record width, relist codes."""

import math

HISTORY_SLOTS = 2          # contact histories are double-buffered: read one parity, write the other
RECORD = 6                 # a contact of the last step (contacts.contact_record): e_s, overlap [m],
                           # f_n, f_s [N], unit normal (x, y)
DEEP_WATER = math.inf      # flow depth [m] before the coupling sets one: every element floats
RELIST_STALE = 1           # relist_now: the lists of the stale logs are rebuilt in this step
RELIST_ALL = 2             # relist_now: every list is rebuilt (after set_log_state)
REJOINING = 2              # alone: the log got a partner in this step's partial relist

