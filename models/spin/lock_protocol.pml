/*
 * The lock protocol of the paper's Section 3.2 (Figure 2), as implemented by lockgrid's LockGrid, in Promela.
 *
 * N agents on a W x H grid of cells (4-connected: W x H x 1 of the 3D zone). Each agent runs the protocol
 * as separate steps, exactly as the C++ code does, so spin explores every interleaving between them:
 *   1. choose   a face neighbour of its current cell (a free, nondeterministic choice)
 *   2. acquire  CAS free -> me on that cell: one atomic step (the hardware CAS), which either succeeds or
 *               fails at once (NONBLOCKING, the implementation) or, in the BLOCKING variant, waits until
 *               the cell is free (what a mutex per cell would do)
 *   3. move     the agent leaves its cell for the next one (in transit it is in both), then arrives
 *   4. release  the previous cell is freed; the next cell becomes the current one
 * A failed acquire means hover: the agent keeps its cell and chooses again.
 *
 * Checked in every reachable state (the monitor process):
 *   MUTEX     the footprints of two agents never overlap: no cell holds two agents, and no swap (two agents
 *             crossing) is possible, since each would need the other's current cell
 *   AT_MOST_2 an agent holds at most two cells (its current and its next)
 *   OWNER     every held cell's owner is the agent whose current or next cell it is
 * Variants (preprocessor flags):
 *   -DBLOCKING          acquire waits on a held cell: spin finds the deadlock (invalid end state)
 *   -DNO_MONITOR        leaves the invariant monitor out (for the deadlock and non-progress runs)
 *   -DRELEASE_FIRST     a broken protocol that releases the current cell before moving: spin finds the
 *                       MUTEX violation (shows the model can fail)
 *   -DNP + spin -l      non-progress cycles: with a free choice of direction, the agents can livelock
 *                       (retry forever without moving) even under weak fairness
 * models/spin/check.sh runs all of them and checks each verdict; docs/lockgrid.md records the results.
 */

#ifndef N
#define N 3
#endif
#ifndef W
#define W 3
#endif
#ifndef H
#define H 2
#endif
#define C (W * H)
#define NONE 255

byte lock[C];     /* the lock table: 0 free, a+1 held by agent a */
/* Ghost state (the model's bookkeeping of where an agent is, updated in the same step as the real one): */
byte cur[N];      /* the agent's current cell: held, and the cell it is in until it has arrived in nxt */
byte nxt[N];      /* the cell it acquired, or NONE */
byte phase[N];    /* AT_CUR: in cur; TRANSIT: physically in both cur and nxt; ARRIVED: in nxt, cur not yet released */
bool started;     /* set once init has placed every agent */
#define AT_CUR 0
#define TRANSIT 1
#define ARRIVED 2

inline choose_neighbour(c, n) {
  if
  :: (c % W) > 0     -> n = c - 1
  :: (c % W) < W - 1 -> n = c + 1
  :: (c / W) > 0     -> n = c - W
  :: (c / W) < H - 1 -> n = c + W
  fi
}

proctype Agent(byte a) {
  byte n;
  bool acquired;
  do
  :: choose_neighbour(cur[a], n);                              /* 1. choose */
#ifdef BLOCKING
     atomic { lock[n] == 0 -> lock[n] = a + 1; nxt[a] = n };  /* 2. acquire, waiting while the cell is held */
     acquired = true;
#else
     atomic {                                                 /* 2. acquire: the CAS succeeds or fails at once */
       if
       :: lock[n] == 0 -> lock[n] = a + 1; nxt[a] = n; acquired = true
       :: else -> acquired = false
       fi
     };
#endif
     if
     :: acquired ->
#ifdef RELEASE_FIRST
        lock[cur[a]] = 0;                                      /* the bug: give the cell up before leaving it */
#endif
        phase[a] = TRANSIT;                                    /* 3. move: leaving cur, entering nxt */
progress_moved:
        phase[a] = ARRIVED;                                    /*    arrived in nxt */
        atomic {                                               /* 4. release the previous cell */
#ifndef RELEASE_FIRST
          lock[cur[a]] = 0;
#endif
          cur[a] = n; nxt[a] = NONE; phase[a] = AT_CUR
        }
     :: else -> skip                                           /* hover: keep the cell, choose again */
     fi
  od
}

/* Footprint of agent a: the cells it is physically in. */
#define IN(a, c) ((phase[a] != ARRIVED && cur[a] == (c)) || (phase[a] != AT_CUR && nxt[a] == (c)))

/* The monitor loops forever, so it is left out (-DNO_MONITOR) of the deadlock and non-progress runs,
 * where it would hide a deadlock and form a non-progress cycle of its own. */
#ifndef NO_MONITOR
active proctype monitor() {
  byte a, b, c, count;
  started;   /* wait for the agents' placement */
  do
  :: d_step {
       a = 0;
       do
       :: a < N ->
          /* AT_MOST_2 and OWNER */
          count = 0;
          c = 0;
          do
          :: c < C ->
             if
             :: lock[c] == a + 1 -> count++; assert(c == cur[a] || c == nxt[a])   /* OWNER */
             :: else -> skip
             fi;
             c++
          :: else -> break
          od;
          assert(count <= 2);                                                        /* AT_MOST_2 */
          /* MUTEX: footprints of a and every b > a are disjoint (vertex and swap) */
          b = a + 1;
          do
          :: b < N ->
             c = 0;
             do
             :: c < C -> assert(!(IN(a, c) && IN(b, c))); c++                         /* MUTEX */
             :: else -> break
             od;
             b++
          :: else -> break
          od;
          a++
       :: else -> break
       od;
       a = 0; b = 0; c = 0; count = 0
     }
  od
}
#endif

init {
  byte a;
  /* Agents start on distinct cells 0, 1, .., N-1 (need N < C), each holding its own cell (takeoff). */
  atomic {
    a = 0;
    do
    :: a < N -> cur[a] = a; nxt[a] = NONE; lock[a] = a + 1; a++
    :: else -> break
    od;
    a = 0;
    do
    :: a < N -> run Agent(a); a++
    :: else -> break
    od;
    started = true
  }
}
