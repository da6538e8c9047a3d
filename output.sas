begin_version
3
end_version
begin_metric
0
end_metric
6
begin_variable
var0
-1
10
Atom atlocation(agent0, loc_0)
Atom atlocation(agent0, loc_1)
Atom atlocation(agent0, loc_2)
Atom atlocation(agent0, loc_3)
Atom atlocation(agent0, loc_4)
Atom atlocation(agent0, loc_5)
Atom atlocation(agent0, loc_6)
Atom atlocation(agent0, loc_7)
Atom atlocation(agent0, loc_8)
Atom atlocation(agent0, loc_9)
end_variable
begin_variable
var1
-1
2
Atom inreceptacle(laptop_1, bed_1)
NegatedAtom inreceptacle(laptop_1, bed_1)
end_variable
begin_variable
var2
-1
2
Atom inreceptacle(laptop_1, dresser_1)
NegatedAtom inreceptacle(laptop_1, dresser_1)
end_variable
begin_variable
var3
-1
2
Atom holds(agent0, laptop_1)
NegatedAtom holds(agent0, laptop_1)
end_variable
begin_variable
var4
-1
2
Atom holdsany(agent0)
NegatedAtom holdsany(agent0)
end_variable
begin_variable
var5
-1
2
Atom inreceptacle(laptop_1, desk_1)
NegatedAtom inreceptacle(laptop_1, desk_1)
end_variable
0
begin_state
8
1
0
1
1
1
end_state
begin_goal
1
5 0
end_goal
159
begin_operator
gotolocation agent0 loc_0 loc_1 desk_1
0
1
0 0 0 1
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_2 drawer_1
0
1
0 0 0 2
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_2 drawer_2
0
1
0 0 0 2
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_2 garbagecan_1
0
1
0 0 0 2
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_3 drawer_3
0
1
0 0 0 3
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_4 drawer_4
0
1
0 0 0 4
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_4 drawer_5
0
1
0 0 0 4
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_5 drawer_6
0
1
0 0 0 5
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_6 drawer_7
0
1
0 0 0 6
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_6 shelf_1
0
1
0 0 0 6
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_6 shelf_3
0
1
0 0 0 6
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_7 dresser_1
0
1
0 0 0 7
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_8 shelf_2
0
1
0 0 0 8
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_9 shelf_4
0
1
0 0 0 9
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_9 shelf_5
0
1
0 0 0 9
1
end_operator
begin_operator
gotolocation agent0 loc_0 loc_9 shelf_6
0
1
0 0 0 9
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_0 bed_1
0
1
0 0 1 0
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_2 drawer_1
0
1
0 0 1 2
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_2 drawer_2
0
1
0 0 1 2
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_2 garbagecan_1
0
1
0 0 1 2
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_3 drawer_3
0
1
0 0 1 3
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_4 drawer_4
0
1
0 0 1 4
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_4 drawer_5
0
1
0 0 1 4
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_5 drawer_6
0
1
0 0 1 5
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_6 drawer_7
0
1
0 0 1 6
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_6 shelf_1
0
1
0 0 1 6
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_6 shelf_3
0
1
0 0 1 6
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_7 dresser_1
0
1
0 0 1 7
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_8 shelf_2
0
1
0 0 1 8
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_9 shelf_4
0
1
0 0 1 9
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_9 shelf_5
0
1
0 0 1 9
1
end_operator
begin_operator
gotolocation agent0 loc_1 loc_9 shelf_6
0
1
0 0 1 9
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_0 bed_1
0
1
0 0 2 0
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_1 desk_1
0
1
0 0 2 1
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_3 drawer_3
0
1
0 0 2 3
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_4 drawer_4
0
1
0 0 2 4
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_4 drawer_5
0
1
0 0 2 4
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_5 drawer_6
0
1
0 0 2 5
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_6 drawer_7
0
1
0 0 2 6
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_6 shelf_1
0
1
0 0 2 6
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_6 shelf_3
0
1
0 0 2 6
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_7 dresser_1
0
1
0 0 2 7
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_8 shelf_2
0
1
0 0 2 8
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_9 shelf_4
0
1
0 0 2 9
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_9 shelf_5
0
1
0 0 2 9
1
end_operator
begin_operator
gotolocation agent0 loc_2 loc_9 shelf_6
0
1
0 0 2 9
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_0 bed_1
0
1
0 0 3 0
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_1 desk_1
0
1
0 0 3 1
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_2 drawer_1
0
1
0 0 3 2
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_2 drawer_2
0
1
0 0 3 2
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_2 garbagecan_1
0
1
0 0 3 2
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_4 drawer_4
0
1
0 0 3 4
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_4 drawer_5
0
1
0 0 3 4
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_5 drawer_6
0
1
0 0 3 5
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_6 drawer_7
0
1
0 0 3 6
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_6 shelf_1
0
1
0 0 3 6
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_6 shelf_3
0
1
0 0 3 6
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_7 dresser_1
0
1
0 0 3 7
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_8 shelf_2
0
1
0 0 3 8
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_9 shelf_4
0
1
0 0 3 9
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_9 shelf_5
0
1
0 0 3 9
1
end_operator
begin_operator
gotolocation agent0 loc_3 loc_9 shelf_6
0
1
0 0 3 9
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_0 bed_1
0
1
0 0 4 0
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_1 desk_1
0
1
0 0 4 1
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_2 drawer_1
0
1
0 0 4 2
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_2 drawer_2
0
1
0 0 4 2
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_2 garbagecan_1
0
1
0 0 4 2
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_3 drawer_3
0
1
0 0 4 3
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_5 drawer_6
0
1
0 0 4 5
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_6 drawer_7
0
1
0 0 4 6
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_6 shelf_1
0
1
0 0 4 6
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_6 shelf_3
0
1
0 0 4 6
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_7 dresser_1
0
1
0 0 4 7
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_8 shelf_2
0
1
0 0 4 8
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_9 shelf_4
0
1
0 0 4 9
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_9 shelf_5
0
1
0 0 4 9
1
end_operator
begin_operator
gotolocation agent0 loc_4 loc_9 shelf_6
0
1
0 0 4 9
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_0 bed_1
0
1
0 0 5 0
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_1 desk_1
0
1
0 0 5 1
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_2 drawer_1
0
1
0 0 5 2
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_2 drawer_2
0
1
0 0 5 2
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_2 garbagecan_1
0
1
0 0 5 2
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_3 drawer_3
0
1
0 0 5 3
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_4 drawer_4
0
1
0 0 5 4
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_4 drawer_5
0
1
0 0 5 4
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_6 drawer_7
0
1
0 0 5 6
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_6 shelf_1
0
1
0 0 5 6
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_6 shelf_3
0
1
0 0 5 6
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_7 dresser_1
0
1
0 0 5 7
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_8 shelf_2
0
1
0 0 5 8
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_9 shelf_4
0
1
0 0 5 9
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_9 shelf_5
0
1
0 0 5 9
1
end_operator
begin_operator
gotolocation agent0 loc_5 loc_9 shelf_6
0
1
0 0 5 9
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_0 bed_1
0
1
0 0 6 0
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_1 desk_1
0
1
0 0 6 1
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_2 drawer_1
0
1
0 0 6 2
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_2 drawer_2
0
1
0 0 6 2
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_2 garbagecan_1
0
1
0 0 6 2
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_3 drawer_3
0
1
0 0 6 3
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_4 drawer_4
0
1
0 0 6 4
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_4 drawer_5
0
1
0 0 6 4
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_5 drawer_6
0
1
0 0 6 5
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_7 dresser_1
0
1
0 0 6 7
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_8 shelf_2
0
1
0 0 6 8
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_9 shelf_4
0
1
0 0 6 9
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_9 shelf_5
0
1
0 0 6 9
1
end_operator
begin_operator
gotolocation agent0 loc_6 loc_9 shelf_6
0
1
0 0 6 9
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_0 bed_1
0
1
0 0 7 0
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_1 desk_1
0
1
0 0 7 1
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_2 drawer_1
0
1
0 0 7 2
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_2 drawer_2
0
1
0 0 7 2
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_2 garbagecan_1
0
1
0 0 7 2
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_3 drawer_3
0
1
0 0 7 3
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_4 drawer_4
0
1
0 0 7 4
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_4 drawer_5
0
1
0 0 7 4
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_5 drawer_6
0
1
0 0 7 5
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_6 drawer_7
0
1
0 0 7 6
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_6 shelf_1
0
1
0 0 7 6
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_6 shelf_3
0
1
0 0 7 6
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_8 shelf_2
0
1
0 0 7 8
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_9 shelf_4
0
1
0 0 7 9
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_9 shelf_5
0
1
0 0 7 9
1
end_operator
begin_operator
gotolocation agent0 loc_7 loc_9 shelf_6
0
1
0 0 7 9
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_0 bed_1
0
1
0 0 8 0
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_1 desk_1
0
1
0 0 8 1
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_2 drawer_1
0
1
0 0 8 2
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_2 drawer_2
0
1
0 0 8 2
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_2 garbagecan_1
0
1
0 0 8 2
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_3 drawer_3
0
1
0 0 8 3
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_4 drawer_4
0
1
0 0 8 4
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_4 drawer_5
0
1
0 0 8 4
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_5 drawer_6
0
1
0 0 8 5
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_6 drawer_7
0
1
0 0 8 6
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_6 shelf_1
0
1
0 0 8 6
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_6 shelf_3
0
1
0 0 8 6
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_7 dresser_1
0
1
0 0 8 7
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_9 shelf_4
0
1
0 0 8 9
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_9 shelf_5
0
1
0 0 8 9
1
end_operator
begin_operator
gotolocation agent0 loc_8 loc_9 shelf_6
0
1
0 0 8 9
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_0 bed_1
0
1
0 0 9 0
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_1 desk_1
0
1
0 0 9 1
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_2 drawer_1
0
1
0 0 9 2
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_2 drawer_2
0
1
0 0 9 2
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_2 garbagecan_1
0
1
0 0 9 2
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_3 drawer_3
0
1
0 0 9 3
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_4 drawer_4
0
1
0 0 9 4
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_4 drawer_5
0
1
0 0 9 4
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_5 drawer_6
0
1
0 0 9 5
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_6 drawer_7
0
1
0 0 9 6
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_6 shelf_1
0
1
0 0 9 6
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_6 shelf_3
0
1
0 0 9 6
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_7 dresser_1
0
1
0 0 9 7
1
end_operator
begin_operator
gotolocation agent0 loc_9 loc_8 shelf_2
0
1
0 0 9 8
1
end_operator
begin_operator
pickupobject agent0 loc_0 laptop_1 bed_1
1
0 0
3
0 3 -1 0
0 4 1 0
0 1 0 1
1
end_operator
begin_operator
pickupobject agent0 loc_1 laptop_1 desk_1
1
0 1
3
0 3 -1 0
0 4 1 0
0 5 0 1
1
end_operator
begin_operator
pickupobject agent0 loc_7 laptop_1 dresser_1
1
0 7
3
0 3 -1 0
0 4 1 0
0 2 0 1
1
end_operator
begin_operator
putobject agent0 loc_0 laptop_1 bed_1 laptoptype bedtype
1
0 0
3
0 3 0 1
0 4 -1 1
0 1 -1 0
1
end_operator
begin_operator
putobject agent0 loc_1 laptop_1 desk_1 laptoptype desktype
1
0 1
3
0 3 0 1
0 4 -1 1
0 5 -1 0
1
end_operator
begin_operator
putobject agent0 loc_7 laptop_1 dresser_1 laptoptype dressertype
1
0 7
3
0 3 0 1
0 4 -1 1
0 2 -1 0
1
end_operator
0
