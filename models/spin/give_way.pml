/*
 * The guided approach's give-way protocol (agents/give_way.hpp) beside the lock protocol (lock_protocol.pml),
 * in Promela.
 *
 * N agents on a W x H grid (agents start on cells 0, 1, ..), with distinct priorities 1..N and agent 1 the
 * lowest (it starts between agents 0 and 2 on a row, so that two agents of higher priority can ask it at
 * once). Each agent loops over separate steps, as
 * the C++ step does, so spin explores every interleaving:
 *   0. take     one exchange of its mailbox with 0 (GiveWay::take); an agent asked by a higher priority
 *               than its own inherits it (the request only changes which cells it tries, which the model
 *               leaves free: every choice is explored anyway)
 *   1. choose   a face neighbour (nondeterministic)
 *   2. acquire  the CAS free -> me, failing at once on a held cell
 *   3. on failure, if a drone holds the cell: ask it, when this agent's (inherited) priority is higher
 *               than the holder's published one: GiveWay::ask's loop, a load, then a CAS that installs the
 *               request unless the word holds one as high or higher, retried when the word changed
 *   4. on success: move (in transit in both cells), then release the previous cell
 * Stamps (freshness) are left out: they only make the reader drop a request, which changes nothing here.
 *
 * Checked in every reachable state (monitor) and at every take:
 *   MUTEX, AT_MOST_2, OWNER  as in lock_protocol.pml: the mailboxes never break the lock invariants, since
 *                            nothing of the give-way protocol writes the lock table
 *   MAX                      a take returns the highest request installed in that agent's mailbox since
 *                            its last take (a ghost record of every install), so no request is overwritten
 *                            by a lower one; an ask that finds one as high or higher installs nothing, its
 *                            request covered by the one it read
 * Variants: -DBLIND_ASK stores the request without the CAS (a load, then a plain store): spin finds a
 * lost request (MAX fails), which shows the check is live.
 * models/spin/check.sh runs them and checks each verdict.
 */

#ifndef N
#define N 3
#endif
#ifndef W
#define W 3
#endif
#ifndef H
#define H 1
#endif
#define C (W * H)
#define NONE 255

byte lock[C];       /* the lock table: 0 free, a+1 held by agent a */
byte mail[N];       /* the mailbox: 0 empty, else the request's priority */
byte published[N];  /* each agent's published priority (own or inherited) */
byte own[N];        /* each agent's own priority */
/* Ghost state. */
byte cur[N], nxt[N], phase[N];
byte asked_max[N];  /* the highest request installed in the agent's mailbox since its last take */
bool started;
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
  byte n, holder, seen, mine, request;
  bool acquired;
  do
  :: /* 0. take */
     atomic {
       request = mail[a]; mail[a] = 0;
       assert(request == asked_max[a]);                       /* MAX */
       asked_max[a] = 0
     };
     if
     :: request > own[a] -> mine = request                    /* inherited */
     :: else -> mine = own[a]
     fi;
     published[a] = mine;
     choose_neighbour(cur[a], n);                             /* 1. choose */
     atomic {                                                 /* 2. acquire: succeeds or fails at once */
       if
       :: lock[n] == 0 -> lock[n] = a + 1; nxt[a] = n; acquired = true; holder = 0
       :: else -> acquired = false; holder = lock[n]
       fi
     };
     if
     :: acquired ->
        phase[a] = TRANSIT;                                   /* 4. move */
        phase[a] = ARRIVED;
        atomic { lock[cur[a]] = 0; cur[a] = n; nxt[a] = NONE; phase[a] = AT_CUR }
     :: !acquired && holder > 0 && published[holder - 1] < mine ->
        /* 3. ask the holder (agent holder - 1): the CAS loop of GiveWay::ask */
        seen = mail[holder - 1];
        do
        :: seen >= mine -> break                              /* covered by the request it read */
        :: else ->
#ifdef BLIND_ASK
           atomic { mail[holder - 1] = mine; if :: asked_max[holder - 1] < mine -> asked_max[holder - 1] = mine :: else -> skip fi };
           break
#else
           atomic {
             if
             :: mail[holder - 1] == seen -> mail[holder - 1] = mine;
                if :: asked_max[holder - 1] < mine -> asked_max[holder - 1] = mine :: else -> skip fi;
                seen = 255                                    /* done */
             :: else -> seen = mail[holder - 1]               /* the CAS failed: it reads the new word */
             fi
           };
           if :: seen == 255 -> break :: else -> skip fi
#endif
        od
     :: else -> skip                                          /* hover */
     fi
  od
}

#define IN(a, c) ((phase[a] != ARRIVED && cur[a] == (c)) || (phase[a] != AT_CUR && nxt[a] == (c)))

active proctype monitor() {
  byte a, b, c, count;
  started;
  do
  :: d_step {
       a = 0;
       do
       :: a < N ->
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

init {
  byte a;
  atomic {
    a = 0;
    do
    :: a < N ->
       cur[a] = a; nxt[a] = NONE; lock[a] = a + 1;
       if
       :: a == 0 -> own[a] = 2
       :: a == 1 -> own[a] = 1
       :: else -> own[a] = a + 1
       fi;
       published[a] = own[a]; a++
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
